<!-- TacStyle folding scene: the wiping scene's arm and gripper; a t-shirt-sized flexcomp cloth
     held at one top corner by a clamp between the fingers and at the other by a scripted partner
     (a mocap body, joined to the cloth's corner vertex by an equality constraint). The clamp rests
     against a 3 x 5 grid of taxel spheres on finger1's inner face; its contact forces on each
     taxel are the tactile reading. Placeholders {{...}} are filled by sim::fold. -->
<mujoco model="tacstyle_fold">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <option timestep="{{timestep}}" gravity="0 0 -9.81" integrator="Euler" iterations="{{iterations}}" cone="pyramidal" solver="CG">
    <!-- the clamp and the taxels belong to a body and its child: let them touch -->
    <flag filterparent="disable"/>
  </option>
  <size memory="16M"/>
  <default>
    <default class="arm"><joint damping="{{kd}}" armature="0.1"/></default>
    <default class="wrist"><joint damping="{{kd_wrist}}" armature="0.05"/><position kp="{{kp_wrist}}"/></default>
    <geom contype="0" conaffinity="0" rgba="0.75 0.75 0.78 1"/>
    <position kp="{{kp}}"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="3 3 0.1" rgba="0.3 0.3 0.3 1"/>
    <body name="partner" mocap="true" pos="{{partner_x}} {{partner_y}} {{partner_z}}">
      <geom type="sphere" size="0.02" rgba="0.9 0.8 0.6 0.6"/>
    </body>
    <body name="base_link" pos="0.8144 0 0.8646" euler="0 0 3.14159265358979">
      <inertial pos="0 0 0.04" mass="1.6185" diaginertia="0.004 0.004 0.004"/>
      <geom type="cylinder" size="0.06 0.04" pos="0 0 0.04"/>
      <body name="shoulder_link" gravcomp="1">
        <joint class="arm" name="j1" axis="0 0 1" range="-3.0543 3.0543"/>
        <inertial pos="0 0 0.1" mass="4.3771" diaginertia="0.01 0.01 0.008"/>
        <geom type="capsule" fromto="0 0 0.05 0 0 0.152" size="0.05"/>
        <body name="upperarm_link" pos="0 0 0.152" euler="1.5707963267949 0 0" gravcomp="1">
          <joint class="arm" name="j2" axis="0 0 1" range="-4.6251 1.4835"/>
          <inertial pos="-0.2125 0 0.14" mass="14.458" diaginertia="0.03 0.25 0.25"/>
          <geom type="capsule" fromto="0 0 0.14 -0.425 0 0.14" size="0.045"/>
          <body name="forearm_link" pos="-0.425 0 0" gravcomp="1">
            <joint class="arm" name="j3" axis="0 0 1" range="-2.8274 2.8274"/>
            <inertial pos="-0.2 0 0.03" mass="7.6737" diaginertia="0.01 0.1 0.1"/>
            <geom type="capsule" fromto="0 0 0.03 -0.395 0 0.03" size="0.035"/>
            <body name="wrist1_link" pos="-0.39501 0 0" gravcomp="1">
              <joint class="wrist" name="j4" axis="0 0 1" range="-4.6251 1.4835"/>
              <inertial pos="0 0 0.05" mass="1.6266" diaginertia="0.002 0.002 0.002"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.1021" size="0.035"/>
              <body name="wrist2_link" pos="0 0 0.1021" euler="1.5707963267949 0 0" gravcomp="1">
                <joint class="wrist" name="j5" axis="0 0 1" range="-3.0543 3.0543"/>
                <inertial pos="0 0 0.05" mass="1.5812" diaginertia="0.002 0.002 0.002"/>
                <geom type="capsule" fromto="0 0 0 0 0 0.102" size="0.035"/>
                <body name="wrist3_link" pos="0 0 0.102" euler="-1.5707963267949 0 0" gravcomp="1">
                  <joint class="wrist" name="j6" axis="0 0 1" range="-3.0543 3.0543"/>
                  <inertial pos="0 0 0.01" mass="0.52542" diaginertia="0.0005 0.0005 0.0005"/>
                  <geom type="cylinder" size="0.035 0.01" pos="0 0 0.01"/>
                  <body name="gripper_base" pos="0 0 0.1" gravcomp="1">
                    <inertial pos="0 0 0.03" mass="0.9" diaginertia="0.002 0.002 0.001"/>
                    <geom type="box" size="0.045 0.035 0.04" pos="0 0 -0.04" rgba="0.2 0.2 0.22 1"/>
                    <site name="grasp_frame" pos="0 0 0.18" size="0.006" rgba="1 0 0 1"/>
                    <body name="finger1" pos="-{{finger_offset}} 0 0.12" gravcomp="1">
                      <joint name="finger1_joint" type="slide" axis="1 0 0" range="-0.04 0.0" damping="5"/>
                      <inertial pos="0 0 0.03" mass="0.08" diaginertia="0.0001 0.0001 0.0001"/>
                      <geom type="box" size="0.006 0.012 0.035" pos="-0.006 0 0.03" rgba="0.3 0.3 0.35 1"/>
{{taxels}}
                      <body name="clamp" pos="{{clamp_x}} 0 0.06">
                        <joint name="clamp_normal" type="slide" axis="1 0 0" stiffness="{{grip_stiffness}}" springref="{{grip_springref}}" damping="{{clamp_damping}}" range="-0.01 0.01"/>
                        <joint name="clamp_tilt_y" type="hinge" axis="0 1 0" stiffness="{{clamp_tilt_stiffness}}" damping="{{clamp_tilt_damping}}" range="-0.3 0.3"/>
                        <joint name="clamp_tilt_z" type="hinge" axis="0 0 1" stiffness="{{clamp_tilt_stiffness}}" damping="{{clamp_tilt_damping}}" range="-0.3 0.3"/>
                        <inertial pos="0 0 0" mass="{{clamp_mass}}" diaginertia="1e-6 1e-6 1e-6"/>
                        <geom name="clamp_plate" type="box" size="{{clamp_half_thickness}} 0.012 0.018" contype="2" conaffinity="2" solref="{{taxel_solref}} 1" rgba="0.9 0.6 0.2 1"/>
                        <site name="clamp_site" size="0.003"/>
                        <flexcomp name="cloth" type="grid" dim="2" count="{{nx}} {{ny}} 1" spacing="{{sx}} {{sy}} 0.01"
                                  pos="{{cloth_x}} {{cloth_cy}} {{cloth_cz}}" xyaxes="0 1 0 0 0 1" mass="{{cloth_mass}}" radius="{{radius}}" rgba="0.2 0.35 0.8 1">
                          <elasticity young="{{young}}" poisson="0.2" thickness="{{thickness}}" damping="{{damping}}" elastic2d="both"/>
                          <contact contype="0" conaffinity="0" selfcollide="none"/>
                          <edge equality="false" damping="{{edge_damping}}"/>
                          <pin id="{{pin_id}}"/>
                        </flexcomp>
                      </body>
                    </body>
                    <body name="finger2" pos="{{finger_offset}} 0 0.12" gravcomp="1">
                      <joint name="finger2_joint" type="slide" axis="1 0 0" range="0.0 0.04" damping="5"/>
                      <inertial pos="0 0 0.03" mass="0.08" diaginertia="0.0001 0.0001 0.0001"/>
                      <geom type="box" size="0.006 0.012 0.035" pos="0.006 0 0.03" rgba="0.3 0.3 0.35 1"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="partner_grasp" body1="partner" body2="{{partner_vertex_body}}" anchor="0 0 0" solref="{{partner_solref}} 1"/>
  </equality>
  <actuator>
    <position name="a1" joint="j1"/>
    <position name="a2" joint="j2"/>
    <position name="a3" joint="j3"/>
    <position class="wrist" name="a4" joint="j4"/>
    <position class="wrist" name="a5" joint="j5"/>
    <position class="wrist" name="a6" joint="j6"/>
    <position name="grip1" joint="finger1_joint" kp="200" kv="5" ctrlrange="-0.04 0"/>
    <position name="grip2" joint="finger2_joint" kp="200" kv="5" ctrlrange="0 0.04"/>
  </actuator>
</mujoco>
