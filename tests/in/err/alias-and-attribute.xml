<!-- `obj` is an alias of `filename`; giving both is an error (which would win is unclear). -->
<scene>
  <triangleMesh filename="../../../scenes/assets/torus.obj" obj="../../../scenes/assets/torus.obj"/>
</scene>
