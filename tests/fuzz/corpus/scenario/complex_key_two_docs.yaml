finger:
  neutral_deg: [50,0,0]
  ? [a, b]
  : 1
goal:
  angles_deg: [85,25,20]
---
x: 1
