%YAML:1.0
---
model: SIMPLE_PINHOLE
width: 640
height: 480
params: [500, 320, 240]
