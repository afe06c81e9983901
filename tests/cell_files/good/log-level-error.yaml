task: rosta
seconds: 1
realtime: {paced: false}
logging: {level: error, plots: false, out: out/log-level-error}
