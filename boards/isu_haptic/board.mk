# isu_haptic board: the 1997 ISU rig (exoskeleton PC cards + PUMA PC cards) by port I/O.
# Static-RAM budget of the image (bytes).
RAM_BUDGET ?= 0x1000000
BOARD_LDLIBS :=
