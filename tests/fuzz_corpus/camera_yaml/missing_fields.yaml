%YAML:1.0
---
model: PINHOLE
width: 640
