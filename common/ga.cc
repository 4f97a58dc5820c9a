// ga: being written.
