// Walking-skeleton view: the victim list from the hub, refreshed every 2 s.
// Issue #8 replaces this with the live map and websocket client.
const statusEl = document.getElementById("status");
// The responder token arrives once in the address (#token=…) and is kept on this tablet only.
const fromHash = new URLSearchParams(location.hash.slice(1)).get("token");
if (fromHash) {
  localStorage.setItem("artemis-token", fromHash);
  history.replaceState(null, "", location.pathname);
}
const token = localStorage.getItem("artemis-token");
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
    cell(victim.robots.join(", ")),
  );
  return tr;
}

async function refresh() {
  try {
    const response = await fetch("/api/v1/victims", { headers: { Authorization: `Bearer ${token}` } });
    if (!response.ok) throw new Error(`hub answered ${response.status}`);
    const victims = (await response.json()).items;
    body.replaceChildren(...victims.map(row));
    statusEl.textContent = `live · ${victims.length} victims`;
  } catch (error) {
    statusEl.textContent = `offline: ${error.message}`;
  }
}

refresh();
setInterval(refresh, 2000);
