// task: being written.
