%YAML:1.0
---
model: PINHOLE
width: 640
height: 480
params: [500, 501, 320, 240]
