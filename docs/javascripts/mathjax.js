// MathJax configuration for pymdownx.arithmatex (generic mode): \( \) inline, \[ \] display.
// MathJax itself is served by the site (assets/mathjax, from the django-static-mathjax package, see
// docs/hooks/site_assets.py); it finds its fonts and extensions next to its own script, so a page
// viewed offline renders its formulas.
window.MathJax = {
  tex: {inlineMath: [["\\(", "\\)"]], displayMath: [["\\[", "\\]"]], processEscapes: true, processEnvironments: true},
  options: {ignoreHtmlClass: ".*|", processHtmlClass: "arithmatex"}
};
// MathJax's own startup typesets the page it is loaded with. Clearing its cache and typesetting again
// on that first page (a race with the startup typeset) leaves the characters without their CSS, so the
// formulas show blank: only a page that mkdocs-material swaps in later (instant navigation) is typeset here.
let hexaFirstPage = true;
document$.subscribe(() => {
  if (hexaFirstPage) {
    hexaFirstPage = false;
    return;
  }
  if (window.MathJax && MathJax.typesetPromise) {
    MathJax.startup.output.clearCache();
    MathJax.typesetClear();
    MathJax.texReset();
    MathJax.typesetPromise();
  }
});
