// New level-1 victims: a banner that stays until acknowledged, and an optional tone.
//
// The tone is synthesised with Web Audio (no sound file to fetch). Browsers allow audio only after
// a user gesture, so it is off until the responder switches it on, which is that gesture.

import { h } from "./dom.js";
import { place } from "./format.js";

const SOUND_KEY = "artemis-sound";

export class Alerts {
  constructor(root, soundButton, { onShow }) {
    this.root = root;
    this.soundButton = soundButton;
    this.onShow = onShow;
    this.pending = new Map(); // victim id -> summary, until acknowledged
    this.audio = null;
    this.soundOn = localStorage.getItem(SOUND_KEY) === "on";
    soundButton.addEventListener("click", () => this.setSound(!this.soundOn));
    this.renderSoundButton();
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
    for (const v of victims) this.pending.set(v.id, v);
    this.render();
    if (this.soundOn) this.beep();
  }

  render() {
    const items = [...this.pending.values()].map((v) =>
      h(
        "div",
        { class: "alert", role: "alert", "data-testid": "alert" },
        h("span", { class: "alert-text" }, `NEW LEVEL 1 · victim #${v.id} · ${place(v)}${v.complaint ? ` · ${v.complaint}` : ""}`),
        h("button", { type: "button", class: "btn", onclick: () => (this.acknowledge(v.id), this.onShow(v.id)) }, "Show"),
        h("button", { type: "button", class: "btn", onclick: () => this.acknowledge(v.id) }, "Acknowledge"),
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
