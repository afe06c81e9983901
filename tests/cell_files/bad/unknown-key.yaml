task: rosta
realtime:
  priorty: 80
