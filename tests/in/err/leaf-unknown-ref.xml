<!-- diffuse and phong refs name ids of their own kind; both unknown here (the first with a suggestion). -->
<scene>
  <material id="m">
    <diffuse id="matte"><albedo value="0.5"/></diffuse>
  </material>
  <material id="n">
    <diffuse ref="mate"/>
    <phong ref="shiny"/>
  </material>
</scene>
