names:
  0: car
  1: truck
  2: car
