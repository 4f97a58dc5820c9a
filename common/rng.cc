// rng: being written.
