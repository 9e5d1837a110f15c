"""The model of the robot and its controller: parameters, gains, references, the spec."""
