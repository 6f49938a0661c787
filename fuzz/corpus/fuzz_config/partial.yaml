pipeline: { min_inliers: 8 }
detector: { name: forstner, options: { grid_rows: 2 } }
