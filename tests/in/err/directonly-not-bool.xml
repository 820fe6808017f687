<!-- directOnly is a bool. -->
<scene>
  <renderer type="pathtracing" directOnly="1"/>
</scene>
