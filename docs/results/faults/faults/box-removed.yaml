# unreachable: a body the plan needs is taken out of the cell
faults:
  - {name: box-removed, when: {after: localize}, do: remove, target: box}
