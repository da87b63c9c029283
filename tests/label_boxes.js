/* The label check of tests/render.sh, run in headless Chromium on a page
   that holds one SVG picture inline: measures every label with getBBox (the
   browser's own font metrics) and writes PASS/FAIL lines into
   a pre element, id label-result:
   - plots: each event label (text.marker-label) and free-length label
     (text.free-length-label) lies inside the plot area (g.plot-area's
     data-left, -top, -width, -height), no two of them overlap, and no
     free-length label meets a curve (a segment of a polyline.series);
   - state drawings: no two member-force labels (text.force-label) or node
     numbers of a structure of nodes (text.node-label) overlap, and each
     lies inside the picture;
   - the catalogue: each cell's labels (text.cell-label) lie inside the
     cell's rectangle and do not overlap. */
(function () {
  var lines = [], svg = document.querySelector('svg'), name = document.title;
  function box(e) { var b = e.getBBox(); return { x0: b.x, x1: b.x + b.width, y0: b.y, y1: b.y + b.height }; }
  function overlap(a, b) { return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1; }
  function inside(a, r) { return a.x0 >= r.x0 - 0.5 && a.x1 <= r.x1 + 0.5 && a.y0 >= r.y0 - 0.5 && a.y1 <= r.y1 + 0.5; }
  function txt(e) { return JSON.stringify(e.textContent); }
  function fmt(b) { return '[' + [b.x0, b.y0, b.x1, b.y1].map(function (x) { return x.toFixed(1); }).join(', ') + ']'; }
  /* whether segment p-q meets box b (sampled at 1/4 px) */
  function meets(b, p, q) {
    var n = Math.max(1, Math.ceil(4 * Math.hypot(q[0] - p[0], q[1] - p[1])));
    for (var i = 0; i <= n; i++) {
      var x = p[0] + (q[0] - p[0]) * i / n, y = p[1] + (q[1] - p[1]) * i / n;
      if (x > b.x0 && x < b.x1 && y > b.y0 && y < b.y1) return true;
    }
    return false;
  }
  function group(texts, panel, what) {
    var boxes = texts.map(box), bad = 0;
    boxes.forEach(function (b, i) {
      if (panel && !inside(b, panel)) {
        lines.push('FAIL: ' + name + ': ' + what + ' ' + txt(texts[i]) + ' ' + fmt(b) + ' outside its panel ' + fmt(panel));
        bad++;
      }
      for (var j = 0; j < i; j++) if (overlap(b, boxes[j])) {
        lines.push('FAIL: ' + name + ': ' + what + 's ' + txt(texts[j]) + ' ' + fmt(boxes[j]) + ' and ' +
                   txt(texts[i]) + ' ' + fmt(b) + ' overlap');
        bad++;
      }
    });
    if (!bad && texts.length)
      lines.push('PASS: ' + name + ': ' + texts.length + ' ' + what + 's (getBBox), none overlapping' +
                 (panel ? ', each inside its panel ' + fmt(panel) : ''));
    return bad;
  }
  try {
    var all = function (sel, root) { return Array.prototype.slice.call((root || svg).querySelectorAll(sel)); };
    var area = svg.querySelector('g.plot-area');
    if (area) {
      var l = Number(area.getAttribute('data-left')), t = Number(area.getAttribute('data-top'));
      var r = { x0: l, y0: t, x1: l + Number(area.getAttribute('data-width')),
                y1: t + Number(area.getAttribute('data-height')) };
      group(all('text.marker-label, text.free-length-label'), r, 'plot label');
      var curves = all('polyline.series').map(function (p) {
        return p.getAttribute('points').trim().split(/\s+/).map(function (s) { return s.split(',').map(Number); });
      });
      all('text.free-length-label').forEach(function (e) {
        var b = box(e), hit = curves.some(function (c) {
          for (var i = 0; i + 1 < c.length; i++) if (meets(b, c[i], c[i + 1])) return true;
          return c.length === 1 && meets(b, c[0], c[0]);
        });
        lines.push((hit ? 'FAIL: ' : 'PASS: ') + name + ': free-length label ' + txt(e) + ' ' + fmt(b) +
                   (hit ? ' sits on a curve' : ' clear of every curve'));
      });
    }
    /* a structure of nodes: its node numbers (--labels) with the forces */
    var forces = all('text.force-label, text.node-label');
    if (forces.length) {
      var vb = svg.viewBox.baseVal;
      group(forces, { x0: 0, y0: 0, x1: vb.width || Number(svg.getAttribute('width')),
                      y1: vb.height || Number(svg.getAttribute('height')) },
            all('text.node-label').length ? 'force or node label' : 'force label');
    }
    all('g.equilibrium').forEach(function (g) {
      var cell = g.querySelector('rect.cell');
      group(all('text.cell-label', g), box(cell), 'cell ' + g.getAttribute('data-index') + ' label');
    });
    if (!lines.length) lines.push('PASS: ' + name + ': no label to check');
  } catch (e) {
    lines.push('FAIL: ' + name + ': the label check threw ' + e);
  }
  var pre = document.createElement('pre');
  pre.id = 'label-result';
  pre.textContent = lines.join('\n');
  document.body.appendChild(pre);
})();
