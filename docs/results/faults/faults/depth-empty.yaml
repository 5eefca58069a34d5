# two depth pictures without points, from the 3rd step on
faults:
  - {name: depth-empty, when: {after_step: 3}, do: spoil-camera, camera: depth, mode: empty, pictures: 2}
