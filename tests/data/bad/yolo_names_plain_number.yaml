names:
- 1.0
- 1.00
