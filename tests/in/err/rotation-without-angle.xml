<!-- rotationX/Y/Z need a finite `angle` in degrees: missing, not a number, not finite. -->
<scene>
  <sceneGraphNode>
    <transformation><rotationX/><rotationY angle="ninety"/><rotationZ angle="nan"/></transformation>
  </sceneGraphNode>
</scene>
