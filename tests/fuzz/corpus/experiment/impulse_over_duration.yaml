experiment:
  push: {impulse_Ns: 1e308}
