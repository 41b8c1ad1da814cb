"""Scripts run in the app's page by the screenshot command and the browser tests
(app/ui/screenshot.py): close viser's software-rendering notice, shrink the 3D view, tell a drawn
canvas from a blank one."""

# Installed before the page's own scripts: closes viser's "Software WebGL rendering detected"
# notice as soon as it is inserted (it appears a few seconds after load, at an unknown time).
CLOSE_SOFTWARE_NOTICE_JS = """
(() => {
  const close = () => {
    for (const n of document.querySelectorAll('.mantine-Notification-root')) {
      if (!n.dataset.exoClosed && n.textContent.includes('Software WebGL')) {
        n.dataset.exoClosed = '1';
        const b = n.querySelector('button');
        if (b) b.click();
      }
    }
  };
  new MutationObserver(close).observe(document, {childList: true, subtree: true});
})();
"""

# Shrinks the 3D view to a few pixels (tests of the panel's numbers). Hiding the canvas instead
# is worse: frames that are never shown are not paced, and Chromium then spends seconds flushing
# them when the page closes.
SMALL_SCENE_JS = """
document.addEventListener('DOMContentLoaded', () => {
  const s = document.createElement('style');
  s.textContent =
    'div:has(> canvas[data-engine]) { width: 48px !important; height: 32px !important; }';
  document.head.appendChild(s);
});
"""

# True once the three.js canvas shows more than a flat background (viser keeps the drawing
# buffer, so it can be read back through a small 2D canvas).
CANVAS_DRAWN_JS = """
() => {
  const c = document.querySelector('canvas[data-engine]');
  if (!c || !c.width || !c.height) return false;
  const t = document.createElement('canvas');
  t.width = 96; t.height = 64;
  const g = t.getContext('2d');
  g.drawImage(c, 0, 0, 96, 64);
  const d = g.getImageData(0, 0, 96, 64).data;
  let s = 0, s2 = 0, n = d.length / 4;
  for (let i = 0; i < d.length; i += 4) {
    const y = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
    s += y; s2 += y * y;
  }
  const mean = s / n;
  return s2 / n - mean * mean > 20.0;
}
"""
