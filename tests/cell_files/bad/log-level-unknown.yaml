task: rosta
logging: {level: loud}
