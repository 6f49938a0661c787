# Built-in stages only: the consumer links the installed vo.
pipeline: { min_inliers: 8 }
detector: { name: forstner, options: { max_features: 150 } }
stereo_matcher: pyramid_correlation
tracker: predicted_correlation
outlier_rejectors: [ rigidity ]
motion_solvers: [ schonemann, ml ]
