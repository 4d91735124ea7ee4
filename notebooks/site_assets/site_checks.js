// What the browser did, written onto <body> for a test to read from the DOM.
(function () {
  function images() {
    var imgs = Array.prototype.slice.call(document.images);
    var pending = imgs.filter(function (i) { return !i.complete; });
    if (pending.length) { setTimeout(images, 100); return; }
    var broken = imgs.filter(function (i) { return !(i.naturalWidth > 0); });
    document.body.setAttribute("data-images-ok", String(imgs.length - broken.length));
    document.body.setAttribute("data-images-broken",
      broken.map(function (i) { return i.getAttribute("src"); }).join(" "));
  }
  function maths() {
    var spans = document.querySelectorAll(".math");
    if (!spans.length) { document.body.setAttribute("data-math-rendered", "0");
                         document.body.setAttribute("data-math-errors", "0"); return; }
    if (!window.MathJax || !MathJax.Hub) { setTimeout(maths, 100); return; }
    MathJax.Hub.Register.StartupHook("End", function () {
      var rendered = 0, errors = 0;
      spans.forEach(function (s) {
        if (s.querySelector(".MathJax_CHTML, .MathJax, .MathJax_Display")) { rendered++; }
        if (s.querySelector(".merror, .noError, .MathJax_Error, mjx-merror")) { errors++; }
      });
      document.body.setAttribute("data-math-spans", String(spans.length));
      document.body.setAttribute("data-math-rendered", String(rendered));
      document.body.setAttribute("data-math-errors", String(errors));
    });
  }
  window.addEventListener("load", function () { images(); maths(); });
})();
