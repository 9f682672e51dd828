# CI stand-in for the Crazyflie firmware's tools/make/oot.mk: only its interface to an app's
# Makefile, i.e. the app's EXTRA_CFLAGS and OOT reach the firmware's make on its command line
# (all, clean). Used by ci/check.sh with `make -n` and `make clean`; never builds anything.
OOT ?= $(PWD)
OOT_ARGS ?= -C $(CRAZYFLIE_BASE) OOT=$(OOT) EXTRA_CFLAGS="$(EXTRA_CFLAGS)"

.PHONY: all clean

all:
	$(MAKE) KBUILD_OUTPUT=$(OOT)/build $(OOT_ARGS)

clean:
	$(MAKE) KBUILD_OUTPUT=$(OOT)/build $(OOT_ARGS) clean
