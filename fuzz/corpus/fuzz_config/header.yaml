%YAML:1.0
---
motion_solvers: [ schonemann, { name: ml } ]
outlier_rejectors: []
