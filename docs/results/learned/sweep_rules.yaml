# setplan learned rules: `setplan rules FILE` lists them; `setplan plan --learn FILE` uses
# and extends them (docs/learning.md)
version: 1
adopt_after: 3
rules:
- id: r1
  operator: place
  level: L1
  status: adopted
  condition:
    arm:
      base: Manipulator
      roles:
        grasp:
          is: bottom
        holds:
          length: 1
          each:
            base: Object
            roles:
              kind:
                is: box
              lid:
                is: lid
              localized:
                is: false
              location:
                is: held
        model:
          is: franka-panda
        tool:
          is: []
  concept: 'place is not refined where arm ∈ Manipulator(grasp: Symbol{''bottom''},
    holds: [Object(kind: Symbol{''box''}, lid: Symbol{''lid''}, localized: Bool{False},
    location: Symbol{''held''})]×1..1, model: Symbol{''franka-panda''}, tool: Array[Symbol]{()})'
  reason: release pose in collision
  evidence: 4
  evidence_situations:
  - 4edd181d5674
  - 78eb1e0482bd
  - c9986816df1d
  - 8ba593394d6d
  first_seen: 2026-12-20T19:43:33Z (box-assembly screws=1, seed 100)
  last_seen: 2026-12-20T19:43:46Z (box-assembly screws=1, seed 100)
  pruned: 549
  evidence_example:
    step: place(arm=right)
    detail:
      arm: right
      what: release pose in collision
      q:
      - 1.59295
      - 1.73469
      - -0.94932
      - -1.29806
      - -1.56763
      - 0.93056
      - 0.54446
      pairs:
      - - right_panda_link5_0
        - table
      - - right_panda_link6_0
        - table
      - - right_panda_link7_0
        - table
      - - right_panda_hand_0
        - table
