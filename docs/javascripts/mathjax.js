// MathJax configuration for pymdownx.arithmatex (generic mode): \( \) inline, \[ \] display.
// MathJax itself is served by the site (assets/mathjax, from the django-static-mathjax package, see
// docs/hooks/site_assets.py); it finds its fonts and extensions next to its own script, so a page
// viewed offline renders its formulas. The menu's speech and braille features are off.
window.MathJax = {
  tex: {inlineMath: [["\\(", "\\)"]], displayMath: [["\\[", "\\]"]], processEscapes: true, processEnvironments: true},
  options: {ignoreHtmlClass: ".*|", processHtmlClass: "arithmatex",
            menuOptions: {settings: {assistiveMml: true, explorer: false}}}
};
document$.subscribe(() => {
  if (window.MathJax && MathJax.typesetPromise) {
    MathJax.startup.output.clearCache();
    MathJax.typesetClear();
    MathJax.texReset();
    MathJax.typesetPromise();
  }
});
