# CI stand-in for the Crazyflie firmware's top-level Makefile: accepts every goal, does nothing.
.PHONY: all clean
all clean:
	@true
