# Labelled rooms of flat.yaml (map metres), for --rooms-file.
- id: living_room
  type: living room
  polygon:
  - [-0.1, -0.1]
  - [5.05, -0.1]
  - [5.05, 3.95]
  - [-0.1, 3.95]
- id: kitchen
  type: kitchen
  polygon:
  - [5.05, -0.1]
  - [9.1, -0.1]
  - [9.1, 2.95]
  - [5.05, 2.95]
- id: bedroom
  type: bedroom
  polygon:
  - [-0.1, 3.95]
  - [3.95, 3.95]
  - [3.95, 7.1]
  - [-0.1, 7.1]
- id: bathroom
  type: bathroom
  polygon:
  - [3.95, 3.95]
  - [6.15, 3.95]
  - [6.15, 7.1]
  - [3.95, 7.1]
- id: study
  type: study
  polygon:
  - [6.15, 2.95]
  - [9.1, 2.95]
  - [9.1, 7.1]
  - [6.15, 7.1]
