extends: no_such_base.yaml
experiment: {stop: 1.0}
