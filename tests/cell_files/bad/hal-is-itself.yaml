task: rosta
hal: hal-is-itself.yaml
