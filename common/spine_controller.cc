// spine_controller: being written.
