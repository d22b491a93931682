"""The HTML report of an output folder (``sceneconv convert ... --out-dir OUT --report``,
``sceneconv report OUT``): ``OUT/report.html``, one self-contained page with a row per
output (a thumbnail, status, time, counts, problems by code, its textures: where each was
found and by which rule, or that it was not; unhandled keywords), its totals, and
filters, sorting and paging in the page.

- :mod:`~sceneconv.htmlreport.build`: records -> pictures -> page, the entry point;
- :mod:`~sceneconv.htmlreport.pictures`: thumbnails and large previews, redrawn only when
  their ``.ma`` changed;
- :mod:`~sceneconv.htmlreport.rows`: the page's data (rows, totals), plain and testable;
- :mod:`~sceneconv.htmlreport.page`: the HTML, with ``page.css`` and ``page.js`` inline.

The per-file data comes from :mod:`sceneconv.batch.records`. The library never prints.
"""
