// New level-1 victims: a banner that stays until acknowledged, and an optional tone.
//
// The tone is synthesised with Web Audio (no sound file to fetch). Browsers allow audio only after
// a user gesture, so it is off until the responder switches it on, which is that gesture.

import { h } from "./dom.js";
import { isHandled, place } from "./format.js";

const SOUND_KEY = "artemis-sound";

export class Alerts {
  constructor(root, soundButton, store, { onShow }) {
    this.root = root;
    this.store = store;
    this.soundButton = soundButton;
    this.onShow = onShow;
    this.pending = new Set(); // victim ids, until acknowledged (or no longer a level 1 to go to)
    this.audio = null;
    this.soundOn = localStorage.getItem(SOUND_KEY) === "on";
    soundButton.addEventListener("click", () => this.setSound(!this.soundOn));
    this.renderSoundButton();
    // A merge moves a victim, a responder reaches one: the banner says what the list says.
    store.subscribe((change) => change.victims && this.pending.size && this.render());
  }

  setSound(on) {
    this.soundOn = on;
    localStorage.setItem(SOUND_KEY, on ? "on" : "off");
    if (on) this.beep();
    this.renderSoundButton();
  }

  renderSoundButton() {
    this.soundButton.textContent = this.soundOn ? "Sound on" : "Sound off";
    this.soundButton.setAttribute("aria-pressed", String(this.soundOn));
  }

  raise(victims) {
    if (!victims.length) return;
    for (const v of victims) this.pending.add(v.id);
    this.render();
    if (this.soundOn) this.beep();
  }

  render() {
    for (const id of this.pending) if (!stillNews(this.store.victims.get(id))) this.pending.delete(id);
    const shown = [...this.pending].map((id) => [id, alertText(this.store.victims.get(id))]);
    // Redrawn only when what it says changed: a redraw between finger-down and up eats the tap.
    const key = JSON.stringify(shown);
    if (key === this.shownKey) return;
    this.shownKey = key;
    const items = shown.map(([id, text]) =>
      h(
        "div",
        { class: "alert", role: "alert", "data-testid": "alert" },
        h("span", { class: "alert-text" }, text),
        h("button", { type: "button", class: "btn", onclick: () => (this.acknowledge(id), this.onShow(id)) }, "Show"),
        h("button", { type: "button", class: "btn", onclick: () => this.acknowledge(id) }, "Acknowledge"),
      ),
    );
    this.root.replaceChildren(...items);
    this.root.hidden = items.length === 0;
  }

  acknowledge(id) {
    this.pending.delete(id);
    this.render();
  }

  beep() {
    try {
      this.audio ??= new AudioContext();
      const t = this.audio.currentTime;
      for (const [i, freq] of [880, 660, 880].entries()) {
        const osc = this.audio.createOscillator();
        const gain = this.audio.createGain();
        osc.frequency.value = freq;
        gain.gain.setValueAtTime(0.4, t + i * 0.25);
        gain.gain.exponentialRampToValueAtTime(0.001, t + i * 0.25 + 0.22);
        osc.connect(gain).connect(this.audio.destination);
        osc.start(t + i * 0.25);
        osc.stop(t + i * 0.25 + 0.23);
      }
    } catch {
      /* no audio device: the banner is the alert */
    }
  }
}

function alertText(v) {
  return `NEW LEVEL 1 · victim #${v.id} · ${place(v)}${v.complaint ? ` · ${v.complaint}` : ""}`;
}

// Someone a medic should still hurry to: merged away, reached by a responder or triaged down, the
// alert is over (a survivor that is a new level 1 raises its own).
function stillNews(victim) {
  return Boolean(victim) && victim.acuity === 1 && !isHandled(victim);
}
