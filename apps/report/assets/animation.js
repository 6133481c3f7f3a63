"use strict";
(function () {
  const data = JSON.parse(document.getElementById("report-data").textContent);
  const speed = 5;
  function setup(a) {
    const robot = document.getElementById("robot-" + a.id);
    const trail = document.getElementById("trail-" + a.id);
    const target = document.getElementById("target-" + a.id);
    const slider = document.getElementById("slider-" + a.id);
    const play = document.getElementById("play-" + a.id);
    const label = document.getElementById("time-" + a.id);
    const marks = [0, 1].map(w => Array.from(robot.querySelectorAll(".mark-" + w)));
    const n = a.t.length;
    const spacing = (2 * a.wheel_radius) / marks[0].length;
    function at(values, i, f) { return i + 1 < n ? values[i] + f * (values[i + 1] - values[i]) : values[i]; }
    function angleAt(values, i, f) {
      if (i + 1 >= n) return values[i];
      let d = values[i + 1] - values[i];
      d = Math.atan2(Math.sin(d), Math.cos(d));
      return values[i] + f * d;
    }
    function draw(t) {
      const ts = a.t[1] - a.t[0];
      const u = Math.max(0, Math.min(n - 1, (t - a.t[0]) / ts));
      const i = Math.min(n - 1, Math.floor(u));
      const f = u - i;
      const x = at(a.x, i, f), y = at(a.y, i, f), th = angleAt(a.theta, i, f);
      robot.setAttribute("transform", "translate(" + x.toFixed(4) + " " + y.toFixed(4) +
                         ") rotate(" + (th * 180 / Math.PI).toFixed(2) + ")");
      target.setAttribute("cx", at(a.x_r, i, f).toFixed(4));
      target.setAttribute("cy", at(a.y_r, i, f).toFixed(4));
      [a.wheel_r, a.wheel_l].forEach((d, w) => {
        const travelled = at(d, i, f);
        marks[w].forEach((m, k) => {
          const offset = ((travelled % spacing) + spacing) % spacing;
          const p = -a.wheel_radius + offset + k * spacing;
          m.setAttribute("x1", p.toFixed(4));
          m.setAttribute("x2", p.toFixed(4));
        });
      });
      const points = [];
      for (let k = 0; k <= i; ++k) points.push(a.x[k].toFixed(4) + "," + a.y[k].toFixed(4));
      points.push(x.toFixed(4) + "," + y.toFixed(4));
      trail.setAttribute("points", points.join(" "));
      label.textContent = "t = " + t.toFixed(1) + " s";
    }
    let playing = false, last = null;
    function frame(now) {
      if (!playing) return;
      if (last !== null) {
        let t = Number(slider.value) + speed * (now - last) / 1000;
        if (t >= a.t[n - 1]) { t = a.t[n - 1]; playing = false; play.textContent = "play"; }
        slider.value = t;
        draw(t);
      }
      last = now;
      if (playing) requestAnimationFrame(frame);
    }
    play.addEventListener("click", () => {
      playing = !playing;
      play.textContent = playing ? "pause" : "play";
      if (playing) {
        if (Number(slider.value) >= a.t[n - 1]) slider.value = a.t[0];
        last = null;
        requestAnimationFrame(frame);
      }
    });
    slider.addEventListener("input", () => draw(Number(slider.value)));
    draw(Number(slider.value));
  }
  data.animations.forEach(setup);
})();
