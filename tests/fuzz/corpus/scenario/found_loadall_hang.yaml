#à¯–Œ
,20]
---
x: ine ?: andeg: [825---
x: 1
 ! ef25,20]
---
x: ine ?: andeg: [825---
x: 1
 ! est ngr    ennoise