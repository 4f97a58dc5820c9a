// body_plan: being written.
