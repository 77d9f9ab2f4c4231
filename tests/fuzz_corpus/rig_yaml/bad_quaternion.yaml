%YAML:1.0
---
body_from_camera_rotation: [2, 0, 0]
