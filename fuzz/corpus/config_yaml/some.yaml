# partial override
max_dist_matching: 0.5
num_threads: 1
deskew: false
max_num_keyscans: 20
