<library path="lib/libsnake_ik_plugins">
  <class name="snake_ik/pseudo_inverse" type="snake_ik::PseudoInversePlugin" base_class_type="snake_ik::IkSolverPlugin">
    <description>Weighted / damped differential IK of the feed and the 16 joints (thesis Algorithm 2).</description>
  </class>
  <class name="snake_ik/ftl" type="snake_ik::FtlPlugin" base_class_type="snake_ik::IkSolverPlugin">
    <description>Follow the leader (thesis Algorithm 3): feeds the whole arm along the spine until the tip reaches a
      target on the spine.</description>
  </class>
  <class name="snake_ik/hybrid" type="snake_ik::HybridPlugin" base_class_type="snake_ik::IkSolverPlugin">
    <description>Hybrid IK (thesis Algorithm 4): joints 1..m follow the spine as one virtual joint, the rest solve the
      full 6-D pose.</description>
  </class>
</library>
