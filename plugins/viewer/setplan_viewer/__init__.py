"""setplan-viewer: `setplan view PLAN.json` writes an offline page that shows what the planner did."""
