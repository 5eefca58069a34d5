# the next depth picture after the first localization is pure noise
faults:
  - {name: depth-noise, when: {after: localize}, do: spoil-camera, camera: depth, mode: noise, pictures: 1}
