<?xml version="1.0"?>
<fdm_config name="B1" version="2.0" release="ALPHA">
  <fileheader>
    <author>written by codegen.jsbsim from the vehicle file; do not edit</author>
    <description>CAV-H forces, mini winged-cone moments, control effectiveness x2 (docs/plant.md 7.1)</description>
    <note>vehicle file sha256 2385a9b8a0253edc96ba964808583e156017b9ea91545fea911c4671da76ac8b</note>
  </fileheader>
  <planet name="spherical, non-rotating Earth of the model">
    <equatorial_radius unit="M">6371000.0</equatorial_radius>
    <polar_radius unit="M">6371000.0</polar_radius>
    <rotation_rate unit="RAD/SEC">0.0</rotation_rate>
    <GM unit="M3/SEC2">398600441800000.0</GM>
    <J2>0.0</J2>
  </planet>
  <metrics>
    <wingarea unit="M2">1.4412</wingarea>
    <wingspan unit="M">1.2001</wingspan>
    <chord unit="M">1.5997</chord>
    <htailarea unit="M2">0.0</htailarea>
    <htailarm unit="M">0.0</htailarm>
    <vtailarea unit="M2">0.0</vtailarea>
    <vtailarm unit="M">0.0</vtailarm>
    <location name="AERORP" unit="M"><x>0.0</x><y>0.0</y><z>0.0</z></location>
    <location name="EYEPOINT" unit="M"><x>0.0</x><y>0.0</y><z>0.0</z></location>
    <location name="VRP" unit="M"><x>0.0</x><y>0.0</y><z>0.0</z></location>
  </metrics>
  <mass_balance>
    <ixx unit="SLUG*FT2">41.67226143416549</ixx>
    <iyy unit="SLUG*FT2">409.4945052787378</iyy>
    <izz unit="SLUG*FT2">409.4945052787378</izz>
    <ixy unit="SLUG*FT2">0.0</ixy>
    <ixz unit="SLUG*FT2">0.0</ixz>
    <iyz unit="SLUG*FT2">0.0</iyz>
    <emptywt unit="KG">907.185</emptywt>
    <location name="CG" unit="M"><x>0.0</x><y>0.0</y><z>0.0</z></location>
  </mass_balance>
  <ground_reactions/>
  <propulsion/>
  <flight_control name="none"/>
  <aerodynamics name="the model's (docs/plant.md 5)">
    <property>fcs/hgv-delta-x-rad</property>
    <property>fcs/hgv-delta-y-rad</property>
    <property>fcs/hgv-delta-z-rad</property>
    <property>hgv/md-x-nm</property>
    <property>hgv/md-y-nm</property>
    <property>hgv/md-z-nm</property>
    <property value="1.0">hgv/plant/lift_scale</property>
    <property value="1.0">hgv/plant/drag_scale</property>
    <property value="1.0">hgv/plant/moment_scale</property>
    <property value="1.0">hgv/plant/control_scale</property>
    <property value="1.0">hgv/plant/static_scale_x</property>
    <property value="1.0">hgv/plant/static_scale_y</property>
    <property value="1.0">hgv/plant/static_scale_z</property>
    <property value="1.0">hgv/plant/damping_scale_x</property>
    <property value="1.0">hgv/plant/damping_scale_y</property>
    <property value="1.0">hgv/plant/damping_scale_z</property>
    <property value="1.0">hgv/plant/control_scale_x</property>
    <property value="1.0">hgv/plant/control_scale_y</property>
    <property value="1.0">hgv/plant/control_scale_z</property>
    <property value="1.0">hgv/plant/cross_coupling_scale</property>
    <property value="1.0">hgv/plant/aileron_scale</property>
    <property value="1.0">hgv/plant/rudder_scale</property>
    <property value="1.0">hgv/plant/elevator_scale</property>
    <property value="1.0">hgv/plant/density_scale</property>
    <function name="hgv/CL">
      <description>the lift coefficient (the CAV-H fit, alpha in degrees)</description>
      <product><property>hgv/plant/lift_scale</property><sum><value>-0.2317</value><product><value>0.0513</value><property>aero/alpha-deg</property></product><product><value>0.2945</value><exp><product><value>-0.1028</value><property>velocities/mach</property></product></exp></product></sum></product>
    </function>
    <function name="hgv/CD">
      <description>the drag coefficient (the CAV-H fit)</description>
      <product><property>hgv/plant/drag_scale</property><sum><value>0.024</value><product><value>0.000724</value><property>aero/alpha-deg</property><property>aero/alpha-deg</property></product><product><value>0.406</value><exp><product><value>-0.323</value><property>velocities/mach</property></product></exp></product></sum></product>
    </function>
    <function name="hgv/mx1">
      <description>the roll moment coefficient mx1 (model axes)</description>
      <sum><product><table name="hgv/table/mx_b">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.0476                -0.0399                -0.0301                 -0.025                -0.0221                -0.0194                -0.0173                -0.0163                -0.0152
           0.10471975511965978                 -0.049                -0.0413                -0.0314                -0.0263                -0.0234                -0.0206                -0.0185                -0.0175                -0.0164
           0.13962634015954636                -0.0504                -0.0426                -0.0328                -0.0276                -0.0247                -0.0219                -0.0197                -0.0187                -0.0176
           0.17453292519943295                -0.0518                 -0.044                -0.0341                -0.0289                 -0.026                -0.0231                 -0.021                  -0.02                -0.0188
           0.20943951023931956                -0.0531                -0.0453                -0.0354                -0.0302                -0.0273                -0.0244                -0.0222                -0.0212                -0.0201
      </tableData>
    </table><property>hgv/plant/moment_scale</property><property>hgv/plant/static_scale_x</property><property>aero/beta-rad</property></product><product><table name="hgv/table/mx_wx">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.0937                -0.0786                -0.0607                 -0.052                -0.0474                -0.0431                -0.0405                -0.0403                  -0.04
           0.10471975511965978                -0.0982                -0.0834                -0.0659                -0.0577                -0.0536                  -0.05                -0.0482                -0.0486                -0.0496
           0.13962634015954636                -0.1047                -0.0901                 -0.073                -0.0653                -0.0617                 -0.059                -0.0582                -0.0592                -0.0617
           0.17453292519943295                 -0.112                -0.0976                -0.0811                -0.0739                -0.0709                -0.0692                -0.0695                -0.0712                -0.0754
           0.20943951023931956                -0.1193                -0.1051                -0.0891                -0.0826                -0.0802                -0.0796                 -0.081                -0.0837                -0.0897
      </tableData>
    </table><property>hgv/plant/moment_scale</property><property>hgv/plant/damping_scale_x</property><product><property>velocities/p-aero-rad_sec</property><property>aero/bi2vel</property></product></product><product><table name="hgv/table/mx_wy">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.1137                -0.0957                -0.0748                -0.0643                -0.0577                -0.0519                -0.0536                -0.0602                -0.0709
           0.10471975511965978                -0.1166                -0.0985                -0.0773                -0.0664                -0.0596                -0.0533                -0.0546                -0.0609                -0.0712
           0.13962634015954636                -0.1194                -0.1011                -0.0796                -0.0685                -0.0614                -0.0547                -0.0557                -0.0618                -0.0716
           0.17453292519943295                -0.1222                -0.1037                 -0.082                -0.0706                -0.0632                -0.0561                -0.0568                -0.0627                -0.0721
           0.20943951023931956                -0.1248                -0.1062                -0.0842                -0.0726                 -0.065                -0.0576                -0.0579                -0.0636                -0.0728
      </tableData>
    </table><property>hgv/plant/moment_scale</property><property>hgv/plant/cross_coupling_scale</property><product><value>-1.0</value><property>velocities/r-aero-rad_sec</property><property>aero/bi2vel</property></product></product><product><table name="hgv/table/mx_dx">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.0135                -0.0135                -0.0135                -0.0135                -0.0136                -0.0136                -0.0136                -0.0137                -0.0137
           0.10471975511965978                -0.0135                -0.0135                -0.0136                -0.0136                -0.0136                -0.0137                -0.0138                -0.0138                -0.0139
           0.13962634015954636                -0.0135                -0.0136                -0.0136                -0.0137                -0.0137                -0.0138                -0.0139                -0.0139                 -0.014
           0.17453292519943295                -0.0136                -0.0136                -0.0137                -0.0137                -0.0138                -0.0139                 -0.014                 -0.014                -0.0142
           0.20943951023931956                -0.0136                -0.0136                -0.0137                -0.0138                -0.0139                 -0.014                -0.0141                -0.0142                -0.0143
      </tableData>
    </table><property>fcs/hgv-delta-x-rad</property><value>2.0</value><property>hgv/plant/control_scale</property><property>hgv/plant/control_scale_x</property><property>hgv/plant/aileron_scale</property></product><product><table name="hgv/table/mx_dy">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                 -0.005                -0.0048                -0.0044                 -0.004                -0.0037                -0.0031                -0.0025                -0.0021                -0.0014
           0.10471975511965978                -0.0047                -0.0045                -0.0042                -0.0038                -0.0034                -0.0029                -0.0023                -0.0019                -0.0012
           0.13962634015954636                -0.0044                -0.0043                -0.0039                -0.0035                -0.0032                -0.0027                -0.0021                -0.0018                -0.0011
           0.17453292519943295                -0.0042                 -0.004                -0.0036                -0.0033                 -0.003                -0.0024                -0.0019                -0.0016                -0.0009
           0.20943951023931956                -0.0039                -0.0037                -0.0034                -0.0031                -0.0027                -0.0022                -0.0017                -0.0014                -0.0007
      </tableData>
    </table><property>fcs/hgv-delta-y-rad</property><value>2.0</value><property>hgv/plant/control_scale</property><property>hgv/plant/control_scale_x</property><property>hgv/plant/rudder_scale</property><property>hgv/plant/cross_coupling_scale</property></product></sum>
    </function>
    <function name="hgv/my1">
      <description>the yaw moment coefficient my1 (model axes, y1 up)</description>
      <sum><product><table name="hgv/table/my_b">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.0568                -0.0394                -0.0019                 0.0295                 0.0499                 0.0629                 0.0682                 0.0741                 0.0834
           0.10471975511965978                -0.0543                -0.0368                 0.0008                 0.0321                 0.0524                 0.0649                 0.0696                 0.0751                 0.0834
           0.13962634015954636                -0.0503                -0.0329                 0.0047                 0.0358                 0.0556                 0.0674                 0.0714                 0.0765                 0.0845
           0.17453292519943295                -0.0463                -0.0289                 0.0083                  0.039                 0.0584                 0.0695                 0.0732                 0.0783                 0.0867
           0.20943951023931956                -0.0433                 -0.026                 0.0108                  0.041                 0.0599                 0.0707                 0.0746                 0.0798                 0.0865
      </tableData>
    </table><property>hgv/plant/moment_scale</property><property>hgv/plant/static_scale_y</property><property>aero/beta-rad</property></product><product><table name="hgv/table/my_wy">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.8072                -0.6934                -0.5595                -0.4951                -0.4589                -0.4218                -0.4043                 -0.411                -0.4435
           0.10471975511965978                -0.8169                -0.7027                -0.5681                -0.5028                -0.4659                -0.4276                 -0.409                 -0.415                -0.4461
           0.13962634015954636                -0.8314                -0.7168                -0.5814                -0.5154                -0.4777                -0.4383                -0.4186                -0.4239                -0.4536
           0.17453292519943295                -0.8491                -0.7341                -0.5979                -0.5312                -0.4927                -0.4523                -0.4316                -0.4362                -0.4647
           0.20943951023931956                -0.8728                -0.7575                -0.6205                 -0.553                -0.5138                -0.4724                -0.4507                -0.4547                -0.4821
      </tableData>
    </table><property>hgv/plant/moment_scale</property><property>hgv/plant/damping_scale_y</property><product><value>-1.0</value><property>velocities/r-aero-rad_sec</property><property>aero/bi2vel</property></product></product><product><table name="hgv/table/my_wx">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.1029                -0.0839                 -0.061                 -0.049                 -0.041                -0.0307                -0.0219                 -0.018                -0.0111
           0.10471975511965978                -0.1029                -0.0839                 -0.061                 -0.049                 -0.041                -0.0307                -0.0219                 -0.018                -0.0111
           0.13962634015954636                -0.1029                -0.0839                 -0.061                 -0.049                 -0.041                -0.0307                -0.0219                 -0.018                -0.0111
           0.17453292519943295                -0.1029                -0.0839                 -0.061                 -0.049                 -0.041                -0.0307                -0.0219                 -0.018                -0.0111
           0.20943951023931956                -0.1029                -0.0839                 -0.061                 -0.049                 -0.041                -0.0307                -0.0219                 -0.018                -0.0111
      </tableData>
    </table><property>hgv/plant/moment_scale</property><property>hgv/plant/cross_coupling_scale</property><product><property>velocities/p-aero-rad_sec</property><property>aero/bi2vel</property></product></product><product><table name="hgv/table/my_dx">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.0017                -0.0017                -0.0018                -0.0019                 -0.002                -0.0021                -0.0022                -0.0023                -0.0025
           0.10471975511965978                -0.0018                -0.0019                 -0.002                -0.0021                -0.0022                -0.0024                -0.0026                -0.0027                 -0.003
           0.13962634015954636                -0.0019                 -0.002                -0.0021                -0.0023                -0.0025                -0.0027                 -0.003                -0.0031                -0.0035
           0.17453292519943295                 -0.002                -0.0021                -0.0023                -0.0025                -0.0027                 -0.003                -0.0033                -0.0035                -0.0039
           0.20943951023931956                -0.0021                -0.0022                -0.0025                -0.0027                 -0.003                -0.0033                -0.0037                -0.0039                -0.0044
      </tableData>
    </table><property>fcs/hgv-delta-x-rad</property><value>2.0</value><property>hgv/plant/control_scale</property><property>hgv/plant/control_scale_y</property><property>hgv/plant/aileron_scale</property><property>hgv/plant/cross_coupling_scale</property></product><product><table name="hgv/table/my_dy">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.0227                -0.0218                -0.0201                -0.0183                -0.0166                 -0.014                -0.0113                -0.0096                -0.0061
           0.10471975511965978                -0.0213                -0.0204                -0.0188                -0.0171                -0.0154                -0.0129                -0.0104                -0.0087                -0.0054
           0.13962634015954636                -0.0199                -0.0191                -0.0175                -0.0159                -0.0143                -0.0119                -0.0094                -0.0078                -0.0046
           0.17453292519943295                -0.0185                -0.0177                -0.0162                -0.0146                -0.0131                -0.0108                -0.0085                 -0.007                -0.0039
           0.20943951023931956                 -0.017                -0.0163                -0.0149                -0.0134                -0.0119                -0.0097                -0.0076                -0.0061                -0.0032
      </tableData>
    </table><property>fcs/hgv-delta-y-rad</property><value>2.0</value><property>hgv/plant/control_scale</property><property>hgv/plant/control_scale_y</property><property>hgv/plant/rudder_scale</property></product></sum>
    </function>
    <function name="hgv/mz1">
      <description>the pitch moment coefficient mz1</description>
      <sum><product><table name="hgv/table/mz_a">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.0885                -0.0801                -0.0641                -0.0491                -0.0352                -0.0164                 0.0001                 0.0098                 0.0259
           0.10471975511965978                -0.0955                -0.0878                -0.0737                -0.0611                -0.0501                -0.0366                -0.0267                 -0.022                -0.0175
           0.13962634015954636                -0.0784                -0.0715                -0.0592                 -0.049                -0.0409                -0.0327                -0.0293                -0.0297                -0.0368
           0.17453292519943295                -0.0534                -0.0472                -0.0368                -0.0289                -0.0238                -0.0209                -0.0241                -0.0295                -0.0482
           0.20943951023931956                -0.0674                -0.0619                -0.0533                -0.0478                -0.0456                -0.0481                -0.0577                -0.0681                -0.0985
      </tableData>
    </table><property>hgv/plant/moment_scale</property><property>hgv/plant/static_scale_z</property><difference><property>aero/alpha-rad</property><value>0.2792526803190927</value></difference></product><product><table name="hgv/table/mz_wz">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.4005                 -0.344                -0.2858                -0.2631                 -0.251                 -0.238                -0.2436                -0.2659                  -0.32
           0.10471975511965978                -0.4406                -0.3842                -0.3265                -0.3047                -0.2937                 -0.283                -0.2916                -0.3164                -0.3762
           0.13962634015954636                 -0.486                -0.4299                -0.3732                -0.3528                -0.3436                -0.3365                -0.3497                -0.3781                -0.4463
           0.17453292519943295                -0.5229                -0.4674                -0.4121                -0.3936                 -0.387                -0.3847                 -0.404                -0.4371                -0.5167
           0.20943951023931956                -0.5639                 -0.509                -0.4555                -0.4396                -0.4362                -0.4401                 -0.467                -0.5061                -0.5996
      </tableData>
    </table><property>hgv/plant/moment_scale</property><property>hgv/plant/damping_scale_z</property><product><property>velocities/q-aero-rad_sec</property><property>aero/ci2vel</property></product></product><product><table name="hgv/table/mz_dz">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                 -0.032                -0.0314                -0.0301                -0.0289                -0.0276                -0.0257                -0.0239                -0.0226                -0.0201
           0.10471975511965978                -0.0332                -0.0326                -0.0314                -0.0301                -0.0289                -0.0271                -0.0253                -0.0241                -0.0217
           0.13962634015954636                -0.0343                -0.0337                -0.0326                -0.0314                -0.0302                -0.0285                -0.0267                -0.0256                -0.0232
           0.17453292519943295                -0.0354                -0.0349                -0.0338                -0.0326                -0.0315                -0.0298                -0.0281                 -0.027                -0.0248
           0.20943951023931956                -0.0366                 -0.036                 -0.035                -0.0339                -0.0328                -0.0312                -0.0296                -0.0285                -0.0263
      </tableData>
    </table><property>fcs/hgv-delta-z-rad</property><value>2.0</value><property>hgv/plant/control_scale</property><property>hgv/plant/control_scale_z</property><property>hgv/plant/elevator_scale</property></product></sum>
    </function>
    <function name="hgv/cz">
      <description>the side-force coefficient (per S_m, along +z3)</description>
      <sum><product><table name="hgv/table/cz_b">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.5399                -0.5287                -0.4763                -0.4216                -0.3861                -0.3707                -0.3686                 -0.358                -0.3484
           0.10471975511965978                -0.5516                -0.5403                -0.4873                -0.4315                -0.3948                -0.3773                -0.3736                -0.3623                -0.3539
           0.13962634015954636                -0.5713                -0.5597                 -0.506                -0.4492                -0.4111                -0.3913                -0.3853                -0.3729                 -0.364
           0.17453292519943295                 -0.592                -0.5806                -0.5268                -0.4696                -0.4309                -0.4096                -0.4017                -0.3878                -0.3756
           0.20943951023931956                -0.6044                -0.5937                -0.5415                -0.4856                -0.4481                -0.4278                -0.4193                -0.4038                -0.3841
      </tableData>
    </table><property>hgv/plant/moment_scale</property><property>aero/beta-rad</property></product><product><table name="hgv/table/cz_dy">
      <independentVar lookup="row">aero/alpha-rad</independentVar>
      <independentVar lookup="column">velocities/mach</independentVar>
      <tableData>
                            5.0                    6.0                    8.0                   10.0                   12.0                   15.0                   18.0                   20.0                   24.0
           0.06981317007977318                -0.0166                 -0.016                -0.0149                -0.0138                -0.0127                 -0.011                -0.0094                -0.0083                 -0.006
           0.10471975511965978                -0.0154                -0.0148                -0.0138                -0.0127                -0.0117                -0.0101                -0.0086                -0.0075                -0.0054
           0.13962634015954636                -0.0142                -0.0137                -0.0127                -0.0117                -0.0107                -0.0092                -0.0077                -0.0068                -0.0048
           0.17453292519943295                 -0.013                -0.0125                -0.0116                -0.0107                -0.0097                -0.0083                -0.0069                 -0.006                -0.0042
           0.20943951023931956                -0.0118                -0.0114                -0.0105                -0.0096                -0.0087                -0.0074                -0.0061                -0.0053                -0.0035
      </tableData>
    </table><property>fcs/hgv-delta-y-rad</property><value>2.0</value><property>hgv/plant/control_scale</property><property>hgv/plant/rudder_scale</property></product></sum>
    </function>
    <axis name="LIFT">
    <function name="hgv/lift_lbs">
      <description>L = q S CL</description>
      <product><property>aero/qbar-psf</property><property>hgv/plant/density_scale</property><property>metrics/Sw-sqft</property><value>0.3357618651124063</value><property>hgv/CL</property></product>
    </function>
    </axis>
    <axis name="DRAG">
    <function name="hgv/drag_lbs">
      <description>D = q S CD</description>
      <product><property>aero/qbar-psf</property><property>hgv/plant/density_scale</property><property>metrics/Sw-sqft</property><value>0.3357618651124063</value><property>hgv/CD</property></product>
    </function>
    </axis>
    <axis name="SIDE">
    <function name="hgv/side_lbs">
      <description>Z = q S_m cz</description>
      <product><property>aero/qbar-psf</property><property>hgv/plant/density_scale</property><property>metrics/Sw-sqft</property><property>hgv/cz</property></product>
    </function>
    </axis>
    <axis name="ROLL">
    <function name="hgv/roll_ftlbs">
      <description>L = Mx1 = q S_m b mx1 + Mdx</description>
      <sum><product><property>aero/qbar-psf</property><property>hgv/plant/density_scale</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>hgv/mx1</property></product><product><property>hgv/md-x-nm</property><value>0.7375621483695506</value></product></sum>
    </function>
    </axis>
    <axis name="PITCH">
    <function name="hgv/pitch_ftlbs">
      <description>M = Mz1 = q S_m c mz1 + Mdz</description>
      <sum><product><property>aero/qbar-psf</property><property>hgv/plant/density_scale</property><property>metrics/Sw-sqft</property><property>metrics/cbarw-ft</property><property>hgv/mz1</property></product><product><property>hgv/md-z-nm</property><value>0.7375621483695506</value></product></sum>
    </function>
    </axis>
    <axis name="YAW">
    <function name="hgv/yaw_ftlbs">
      <description>N = -My1 = -(q S_m b my1 + Mdy)</description>
      <sum><product><value>-1.0</value><property>aero/qbar-psf</property><property>hgv/plant/density_scale</property><property>metrics/Sw-sqft</property><property>metrics/bw-ft</property><property>hgv/my1</property></product><product><value>-1.0</value><product><property>hgv/md-y-nm</property><value>0.7375621483695506</value></product></product></sum>
    </function>
    </axis>
  </aerodynamics>
</fdm_config>
