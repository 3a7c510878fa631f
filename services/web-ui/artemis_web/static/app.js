// Walking-skeleton view: the victim list from the hub, refreshed every 2 s.
// Issue #8 replaces this with the live map and websocket client.
const statusEl = document.getElementById("status");
const body = document.getElementById("victims");

function cell(text, className) {
  const td = document.createElement("td");
  td.textContent = text;
  if (className) td.className = className;
  return td;
}

function row(victim) {
  const tr = document.createElement("tr");
  const where = victim.x_m === null ? "—" : `${victim.x_m.toFixed(1)}, ${victim.y_m.toFixed(1)}`;
  tr.append(
    cell(victim.id),
    cell(victim.acuity ?? "—", victim.acuity ? `acuity-${victim.acuity}` : ""),
    cell(victim.state.replace("_", " ")),
    cell(where),
    cell(new Date(victim.found_at).toLocaleTimeString()),
    cell(victim.observations.map((o) => o.robot_id).join(", ")),
  );
  return tr;
}

async function refresh() {
  try {
    const response = await fetch("/api/v1/victims");
    if (!response.ok) throw new Error(`hub answered ${response.status}`);
    const victims = await response.json();
    body.replaceChildren(...victims.map(row));
    statusEl.textContent = `live · ${victims.length} victims`;
  } catch (error) {
    statusEl.textContent = `offline: ${error.message}`;
  }
}

refresh();
setInterval(refresh, 2000);
