,'names':
- car
