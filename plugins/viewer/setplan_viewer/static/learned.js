/* setplan plan inspector, "Learned rules": the rules a run with --learn used and learned, each
 * with its evidence and, where the plan file has one, a failed pose from that evidence drawn as
 * a red ghost of the arm (viewer.js's showFailure). Registers a section viewer.js adds. */
(window.setplanSections = window.setplanSections || []).push(function (v) {
  "use strict";
  const rules = v.D.learned || [];
  if (!rules.length) return;
  const sec = v.section("Learned rules (" + rules.length + ")", true);
  sec.root.id = "learned";
  for (const r of rules) {
    const d = v.el("div", "rule " + r.status);
    d.dataset.rule = r.id;
    d.appendChild(v.el("div", "rule-head", `${r.id} [${r.status}] ${r.level} ${r.operator}: not refined where ${r.describe}`));
    d.appendChild(v.el("div", "reason", `${r.reason}; evidence: ${r.evidence} failed situation(s); ` +
      `pruned ${r.pruned} step(s); first seen ${r.first_seen}; last seen ${r.last_seen}`));
    if (r.note) d.appendChild(v.el("div", "reason", r.note));
    if (r.ghost && v.replay) {
      const b = v.el("button", "show3d", "show failed pose in 3D");
      b.title = `one failure from its evidence: ${r.example_step}`;
      b.addEventListener("click", ev => {
        ev.preventDefault();
        v.showFailure({ step: r.example_step + " (evidence of " + r.id + ")", level: r.level, reason: r.reason,
                        ghost: r.ghost }, { children: [] });
      });
      d.appendChild(b);
    }
    sec.body.appendChild(d);
  }
});
