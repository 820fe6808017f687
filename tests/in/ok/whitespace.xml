<!--
  whitespace: inside vector values any run of XML whitespace (spaces, tabs,
  newlines) separates the numbers, and leading/trailing whitespace is
  ignored (my reading; SEMANTICS only says "whitespace separates").
  Attribute values here contain tabs, double spaces and a newline.
  Expected: the same triangle as defaults.xml, bound to a 0.5 grey, and no
  warning.
-->
<scene>
  <triangleMesh>
    <material><diffuse><albedo value=" 0.5	 "/></diffuse></material>
    <triangle>
      <vertex v="  1   -1	3 "/>
      <vertex v="-1
                 -1 3"/>
      <vertex   v = "0 1 3" />
    </triangle>
  </triangleMesh>
</scene>
