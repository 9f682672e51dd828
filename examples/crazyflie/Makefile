# BatDeck obstacle avoidance: an out-of-tree app for the Crazyflie firmware.
#
#   make -C examples/crazyflie CRAZYFLIE_BASE=/path/to/crazyflie-firmware cf2_defconfig
#   make -C examples/crazyflie CRAZYFLIE_BASE=/path/to/crazyflie-firmware -j8
#   make -C examples/crazyflie CRAZYFLIE_BASE=/path/to/crazyflie-firmware cload
#
# The firmware's build (Kbuild) does the work: tools/make/oot.mk runs it on this folder, with
# the output in build/. SonicLib (TDK's ICU driver) is not part of batdeck: put it in
# soniclib/ with a Kbuild of your own (README.md says what it needs).

# The firmware checkout; a path relative to this folder, or absolute.
CRAZYFLIE_BASE ?= ../../../crazyflie-firmware

# batdeck's headers (the repository that holds this folder).
BATDECK_ROOT ?= $(abspath $(CURDIR)/../..)
export BATDECK_INCLUDE := $(abspath $(BATDECK_ROOT)/include)
# SonicLib's root (the folder holding invn/soniclib/soniclib.h); compiled from soniclib/.
SONICLIB_DIR ?= $(CURDIR)/soniclib
export BATDECK_SONICLIB_DIR := $(abspath $(SONICLIB_DIR))

# The ICU-30201 talks SPI mode 3; the firmware's deck SPI driver is mode 0 unless it is built
# with DECK_SPI_MODE3, which applies to every deck on the bus. Set to 0 to keep mode 0.
# `override`: a plain += loses against `make EXTRA_CFLAGS=...` on the command line, which
# would silently drive the ICU in mode 0 (ci/check.sh tests every way of passing it).
BATDECK_SPI_MODE3 ?= 1
ifeq ($(BATDECK_SPI_MODE3),1)
ifeq ($(filter -DDECK_SPI_MODE3,$(EXTRA_CFLAGS)),)
override EXTRA_CFLAGS += -DDECK_SPI_MODE3
endif
endif

# make -C does not update $(PWD), which oot.mk uses by default.
OOT := $(CURDIR)
OOT_CONFIG := $(CURDIR)/app-config
OOT_USES_CXX := 1

ifeq ($(filter clean menuconfig nconfig xconfig gconfig %_defconfig,$(MAKECMDGOALS)),)
ifeq ($(wildcard $(BATDECK_SONICLIB_DIR)/invn/soniclib/soniclib.h),)
$(error SonicLib not found: expected $(BATDECK_SONICLIB_DIR)/invn/soniclib/soniclib.h (set SONICLIB_DIR, see README.md))
endif
endif
ifeq ($(wildcard $(CRAZYFLIE_BASE)/tools/make/oot.mk),)
$(error Crazyflie firmware not found at $(CRAZYFLIE_BASE) (set CRAZYFLIE_BASE, see README.md))
endif

include $(CRAZYFLIE_BASE)/tools/make/oot.mk

# The firmware's clean removes what lies under build/, but Kbuild writes an out-of-tree app's
# objects next to its sources, where the next build would reuse them: remove them too.
# `soniclib/` with the slash: find then descends into a symlinked SonicLib as well.
BATDECK_OBJECTS = \( -name '*.o' -o -name '*.a' -o -name '.*.cmd' -o -name '.*.d' \
                  -o -name '.*.tmp' -o -name '*.su' -o -name '*.ci' \) -type f
.PHONY: batdeck-clean-objects
clean: batdeck-clean-objects
batdeck-clean-objects:
	find $(OOT) -maxdepth 1 $(BATDECK_OBJECTS) -delete
	find $(OOT)/src $(wildcard $(OOT)/soniclib/) $(BATDECK_OBJECTS) -delete
