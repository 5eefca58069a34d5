# The designer's product file: parts (a box, cylinder or mesh each), holes and the assembly goal.
product: box-assembly
description: Mount a lid on a box and fasten it with screws.
parts:
  box:
    size: [0.10, 0.06, 0.05]
  lid:
    size: [0.10, 0.06, 0.012]
  screw:
    shape: cylinder
    size: [0.008, 0.008, 0.02]    # diameter, diameter, length
screws:
  default: 4
  min: 1
  max: 1000
goal:
  lid_attached: true
  screws_inserted: all
