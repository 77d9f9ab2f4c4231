%YAML:1.0
---
body_from_camera_rotation: [1, 0, 0, 0]
body_from_camera_translation: [0, 0, 0]
