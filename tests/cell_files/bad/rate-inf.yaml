task: rosta
rate: .inf
