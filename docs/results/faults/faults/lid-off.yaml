# a seated part knocked off its seat right after it was assembled (an undone effect)
faults:
  - {name: lid-off, when: {after: assemble}, do: detach, from: seat, target: lid}
