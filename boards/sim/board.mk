# sim board: the rig emulated at register level over a physics plant (boards/sim/).
# Static-RAM budget of the image (bytes): the plant and the scenario live in static state too.
RAM_BUDGET ?= 0x4000000
BOARD_LDLIBS :=
