names:
  0: car
  2: bus
