%YAML:1.0
---
body_from_camera_rotation: [0.7071068, 0, 0, 0.7071068]
body_from_camera_translation: [0.3, 0, 0.1]
