experiment: &a {stop: 1.0, again: *a}
components: &c [*c]
