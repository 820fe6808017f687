<!-- <compound> takes only `id` or `ref` (here a misspelt `ref`). -->
<scene>
  <material id="m"><compound rev="x"><diffuse/></compound></material>
</scene>
