extends: extends_itself.yaml
experiment: {stop: 1.0}
