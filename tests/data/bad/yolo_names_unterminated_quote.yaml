names:
  - car
  - "truck
  - bus
