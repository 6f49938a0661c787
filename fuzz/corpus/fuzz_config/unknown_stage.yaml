detector: { name: nope }
