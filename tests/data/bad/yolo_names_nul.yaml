names:
  0: car
  1: "tr\u0000uck"
