names: [car, truck]
nc: 2
names: [bus]
