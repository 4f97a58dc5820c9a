# ercs_worker: Bullet simulation of one job, and the ercs-worker binary.
