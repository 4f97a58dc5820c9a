// sweep_config: being written.
