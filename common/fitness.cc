// fitness: being written.
