names:
  carêÏ: car
