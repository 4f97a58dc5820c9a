// genes: being written.
