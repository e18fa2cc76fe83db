finger:
  neutral_deg: [50,0,0]
  sigma: 0
  sigma: 0.2
goal:
  angles_deg: [85,25,20]
