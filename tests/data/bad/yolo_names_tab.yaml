names:
- car
-	bus
