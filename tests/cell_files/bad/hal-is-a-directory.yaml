task: rosta
hal: ../bad
