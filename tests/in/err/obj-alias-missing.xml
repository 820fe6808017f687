<!-- the `obj` alias of `filename` (warned) naming a missing file (error). -->
<scene>
  <triangleMesh obj="missing.obj"/>
</scene>
