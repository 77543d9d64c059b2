"""The two implementations of one control step: the readable one and the compiled one."""
