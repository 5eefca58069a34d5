# unreachable: the tool tipped onto its side (no skill of the cell rights it)
faults:
  - {name: tool-tipped, when: {after: localize_tool}, do: tip, target: {kind: tool}}
