<?xml version="1.0" encoding="UTF-8" standalone="yes"?>
<rtc:RtcProfile xmlns:rtc="http://www.openrtp.org/namespaces/rtc" xmlns:rtcDoc="http://www.openrtp.org/namespaces/rtc_doc" xmlns:rtcExt="http://www.openrtp.org/namespaces/rtc_ext" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" rtc:id="RTC:rh-handctrlwrapper:Manipulator:RH_HandCtrlWrapper:1.0.0" rtc:version="0.3">
    <rtc:BasicInfo xsi:type="rtcExt:basic_info_ext" rtc:name="RH_HandCtrlWrapper" rtc:componentType="STATIC" rtc:activityType="PERIODIC" rtc:componentKind="DataFlowComponent" rtc:category="Manipulator" rtc:description="RH gripper open/close velocity wrapper (used with RMRC)" rtc:executionRate="1000.0" rtc:executionType="PeriodicExecutionContext" rtc:maxInstances="1" rtc:vendor="rh-handctrlwrapper" rtc:version="1.0.0" rtc:creationDate="2026-12-21T00:00:00+00:00" rtc:updateDate="2026-12-21T18:39:14+00:00">
        <rtcDoc:Doc rtcDoc:description="Controls the open/close velocity of the gripper of the NEDO Reference Hardware (RH) arm, used together with an RMRC component: JointGripVel = RMRC's joint velocities followed by the gripper velocity its state machine commands; Th = the measured joint angles. com_tool_ctrl opens, closes and stops the gripper." rtcDoc:inout="in: JointVel (from RMRC), ThPos (from the RH unit); out: Th (to RMRC), JointGripVel (to the RH unit), GripperStatus" rtcDoc:algorithm="each cycle: the newest valid ThPos and JointVel in, the gripper state machine (gripper_logic.py) stepped, the outputs written; stale or invalid input is never passed on" rtcDoc:creator="RH_HandCtrlWrapper developers" rtcDoc:license="MIT" rtcDoc:reference="docs/spec.md (the component's specification); README.md" />
    </rtc:BasicInfo>
    <rtc:Actions>
        <rtc:OnInitialize xsi:type="rtcDoc:action_status_doc" rtc:implemented="true" />
        <rtc:OnFinalize xsi:type="rtcDoc:action_status_doc" rtc:implemented="true" />
        <rtc:OnStartup xsi:type="rtcDoc:action_status_doc" rtc:implemented="false" />
        <rtc:OnShutdown xsi:type="rtcDoc:action_status_doc" rtc:implemented="false" />
        <rtc:OnActivated xsi:type="rtcDoc:action_status_doc" rtc:implemented="true" />
        <rtc:OnDeactivated xsi:type="rtcDoc:action_status_doc" rtc:implemented="true" />
        <rtc:OnAborting xsi:type="rtcDoc:action_status_doc" rtc:implemented="true" />
        <rtc:OnError xsi:type="rtcDoc:action_status_doc" rtc:implemented="true" />
        <rtc:OnReset xsi:type="rtcDoc:action_status_doc" rtc:implemented="false" />
        <rtc:OnExecute xsi:type="rtcDoc:action_status_doc" rtc:implemented="true" />
        <rtc:OnStateUpdate xsi:type="rtcDoc:action_status_doc" rtc:implemented="false" />
        <rtc:OnRateChanged xsi:type="rtcDoc:action_status_doc" rtc:implemented="false" />
        <rtc:OnAction xsi:type="rtcDoc:action_status_doc" rtc:implemented="false" />
        <rtc:OnModeChanged xsi:type="rtcDoc:action_status_doc" rtc:implemented="false" />
    </rtc:Actions>
    <rtc:ConfigurationSet>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="max_width" rtc:type="double" rtc:defaultValue="0.07" rtc:unit="length_unit" rtcExt:variableName="max_width">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:propertyIsGreaterThan rtc:matchCase="false">
                        <rtc:Literal>0</rtc:Literal>
                    </rtc:propertyIsGreaterThan>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="max_width" rtcDoc:defaultValue="0.07" rtcDoc:description="maximum opening width; applies: live" rtcDoc:unit="length_unit" rtcDoc:range="0&lt;x" rtcDoc:constraint="0&lt;x; &lt;= the stroke (0.07 m)" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="grip_vel" rtc:type="double" rtc:defaultValue="0.01" rtc:unit="length_unit/s" rtcExt:variableName="grip_vel">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:propertyIsGreaterThan rtc:matchCase="false">
                        <rtc:Literal>0</rtc:Literal>
                    </rtc:propertyIsGreaterThan>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="grip_vel" rtcDoc:defaultValue="0.01" rtcDoc:description="open/close velocity; applies: live" rtcDoc:unit="length_unit/s" rtcDoc:range="0&lt;x" rtcDoc:constraint="0&lt;x; &lt;= speed_limit; &gt;= 2 * stall_distance / stall_time" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="jointnum" rtc:type="int" rtc:defaultValue="6" rtc:unit="" rtcExt:variableName="jointnum">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:propertyIsBetween>
                        <rtc:LowerBoundary>1</rtc:LowerBoundary>
                        <rtc:UpperBoundary>64</rtc:UpperBoundary>
                    </rtc:propertyIsBetween>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="jointnum" rtcDoc:defaultValue="6" rtcDoc:description="number of arm joints; sets the port lengths; applies: activation" rtcDoc:unit="" rtcDoc:range="1&lt;=x&lt;=64" rtcDoc:constraint="1&lt;=x&lt;=64" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="spin" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="length_unit" rtc:type="string" rtc:defaultValue="m" rtc:unit="" rtcExt:variableName="length_unit">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:Or>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsEqualTo rtc:matchCase="true">
                                    <rtc:Literal>m</rtc:Literal>
                                </rtc:propertyIsEqualTo>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsEqualTo rtc:matchCase="true">
                                    <rtc:Literal>mm</rtc:Literal>
                                </rtc:propertyIsEqualTo>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                    </rtc:Or>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="length_unit" rtcDoc:defaultValue="m" rtcDoc:description="unit of the width on ThPos, the gripper velocity on JointGripVel, GripperStatus and every length parameter here; applies: activation" rtcDoc:unit="" rtcDoc:range="(m,mm)" rtcDoc:constraint="(m,mm)" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="radio" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="tolerance" rtc:type="double" rtc:defaultValue="0.0005" rtc:unit="length_unit" rtcExt:variableName="tolerance">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:propertyIsGreaterThan rtc:matchCase="false">
                        <rtc:Literal>0</rtc:Literal>
                    </rtc:propertyIsGreaterThan>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="tolerance" rtcDoc:defaultValue="0.0005" rtcDoc:description="band around 0 and max_width taken as closed / open; applies: live" rtcDoc:unit="length_unit" rtcDoc:range="0&lt;x" rtcDoc:constraint="0&lt;x; &lt;= the stroke (0.07 m); &lt; max_width / 2" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="stall_distance" rtc:type="double" rtc:defaultValue="0.0005" rtc:unit="length_unit" rtcExt:variableName="stall_distance">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:propertyIsGreaterThan rtc:matchCase="false">
                        <rtc:Literal>0</rtc:Literal>
                    </rtc:propertyIsGreaterThan>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="stall_distance" rtcDoc:defaultValue="0.0005" rtcDoc:description="less progress than this within stall_time is a stall (closing: object grasped; opening: obstruction); applies: live" rtcDoc:unit="length_unit" rtcDoc:range="0&lt;x" rtcDoc:constraint="0&lt;x; &lt;= the stroke (0.07 m); &lt;= grip_vel * stall_time / 2" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="stall_time" rtc:type="double" rtc:defaultValue="0.2" rtc:unit="s" rtcExt:variableName="stall_time">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:And>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsGreaterThan rtc:matchCase="false">
                                    <rtc:Literal>0</rtc:Literal>
                                </rtc:propertyIsGreaterThan>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsLessThanOrEqualTo rtc:matchCase="false">
                                    <rtc:Literal>3600</rtc:Literal>
                                </rtc:propertyIsLessThanOrEqualTo>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                    </rtc:And>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="stall_time" rtcDoc:defaultValue="0.2" rtcDoc:description="window of the stall detection; applies: live" rtcDoc:unit="s" rtcDoc:range="0&lt;x&lt;=3600" rtcDoc:constraint="0&lt;x&lt;=3600" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="motion_timeout" rtc:type="double" rtc:defaultValue="0.0" rtc:unit="s" rtcExt:variableName="motion_timeout">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:propertyIsBetween>
                        <rtc:LowerBoundary>0</rtc:LowerBoundary>
                        <rtc:UpperBoundary>3600</rtc:UpperBoundary>
                    </rtc:propertyIsBetween>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="motion_timeout" rtcDoc:defaultValue="0.0" rtcDoc:description="longest motion; 0 = a full stroke's time * 1.5 + 1 s; applies: live" rtcDoc:unit="s" rtcDoc:range="0&lt;=x&lt;=3600" rtcDoc:constraint="0&lt;=x&lt;=3600; 0 or &gt;= a full stroke's time (max_width / grip_vel)" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="hold_vel" rtc:type="double" rtc:defaultValue="0.0" rtc:unit="length_unit/s" rtcExt:variableName="hold_vel">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:propertyIsGreaterThanOrEqualTo rtc:matchCase="false">
                        <rtc:Literal>0</rtc:Literal>
                    </rtc:propertyIsGreaterThanOrEqualTo>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="hold_vel" rtcDoc:defaultValue="0.0" rtcDoc:description="closing velocity kept after a grasp (0 = none); applies: live" rtcDoc:unit="length_unit/s" rtcDoc:range="0&lt;=x" rtcDoc:constraint="0&lt;=x; &lt;= speed_limit; &lt;= grip_vel" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="width_timeout" rtc:type="double" rtc:defaultValue="0.1" rtc:unit="s" rtcExt:variableName="width_timeout">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:And>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsGreaterThan rtc:matchCase="false">
                                    <rtc:Literal>0</rtc:Literal>
                                </rtc:propertyIsGreaterThan>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsLessThanOrEqualTo rtc:matchCase="false">
                                    <rtc:Literal>3600</rtc:Literal>
                                </rtc:propertyIsLessThanOrEqualTo>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                    </rtc:And>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="width_timeout" rtcDoc:defaultValue="0.1" rtcDoc:description="a motion stops when no valid ThPos came for this long; applies: live" rtcDoc:unit="s" rtcDoc:range="0&lt;x&lt;=3600" rtcDoc:constraint="0&lt;x&lt;=3600" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="jointvel_timeout" rtc:type="double" rtc:defaultValue="0.1" rtc:unit="s" rtcExt:variableName="jointvel_timeout">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:And>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsGreaterThan rtc:matchCase="false">
                                    <rtc:Literal>0</rtc:Literal>
                                </rtc:propertyIsGreaterThan>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsLessThanOrEqualTo rtc:matchCase="false">
                                    <rtc:Literal>3600</rtc:Literal>
                                </rtc:propertyIsLessThanOrEqualTo>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                    </rtc:And>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="jointvel_timeout" rtcDoc:defaultValue="0.1" rtcDoc:description="joint velocities older than this (a stale RMRC) are sent as zeros; applies: live" rtcDoc:unit="s" rtcDoc:range="0&lt;x&lt;=3600" rtcDoc:constraint="0&lt;x&lt;=3600" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="status_rate" rtc:type="double" rtc:defaultValue="10.0" rtc:unit="Hz" rtcExt:variableName="status_rate">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:And>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsGreaterThan rtc:matchCase="false">
                                    <rtc:Literal>0</rtc:Literal>
                                </rtc:propertyIsGreaterThan>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsLessThanOrEqualTo rtc:matchCase="false">
                                    <rtc:Literal>1000</rtc:Literal>
                                </rtc:propertyIsLessThanOrEqualTo>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                    </rtc:And>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="status_rate" rtcDoc:defaultValue="10.0" rtcDoc:description="rate of the periodic GripperStatus write (changes are written at once); at most the execution context's rate; applies: live" rtcDoc:unit="Hz" rtcDoc:range="0&lt;x&lt;=1000" rtcDoc:constraint="0&lt;x&lt;=1000" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="speed_limit" rtc:type="double" rtc:defaultValue="0" rtc:unit="length_unit/s" rtcExt:variableName="speed_limit">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:propertyIsGreaterThanOrEqualTo rtc:matchCase="false">
                        <rtc:Literal>0</rtc:Literal>
                    </rtc:propertyIsGreaterThanOrEqualTo>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="speed_limit" rtcDoc:defaultValue="0" rtcDoc:description="the gripper's speed limit, which grip_vel and hold_vel may not exceed (a description of the unit); 0 = the RH unit's, 0.05 m/s (an assumption: the spec gives none); applies: activation" rtcDoc:unit="length_unit/s" rtcDoc:range="0&lt;=x" rtcDoc:constraint="0&lt;=x; &lt;= 1 m/s" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="text" />
        </rtc:Configuration>
        <rtc:Configuration xsi:type="rtcExt:configuration_ext" rtc:name="interfaces" rtc:type="string" rtc:defaultValue="gripper,mci" rtc:unit="" rtcExt:variableName="interfaces">
            <rtc:Constraint>
                <rtc:ConstraintUnitType>
                    <rtc:Or>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsEqualTo rtc:matchCase="true">
                                    <rtc:Literal>gripper</rtc:Literal>
                                </rtc:propertyIsEqualTo>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                        <rtc:Constraint>
                            <rtc:ConstraintUnitType>
                                <rtc:propertyIsEqualTo rtc:matchCase="true">
                                    <rtc:Literal>mci</rtc:Literal>
                                </rtc:propertyIsEqualTo>
                            </rtc:ConstraintUnitType>
                        </rtc:Constraint>
                    </rtc:Or>
                </rtc:ConstraintUnitType>
            </rtc:Constraint>
            <rtcDoc:Doc rtcDoc:dataname="interfaces" rtcDoc:defaultValue="gripper,mci" rtcDoc:description="interfaces offered beside the spec's: gripper (RTC::Gripper port Gripper, OutPort GripperState), mci (JARA MCI ports ManipulatorCommonInterface_Middle and _Common); none for neither; applies: init" rtcDoc:unit="" rtcDoc:range="(gripper,mci)" rtcDoc:constraint="(gripper,mci)" />
            <rtcExt:Properties rtcExt:name="__widget__" rtcExt:value="checkbox" />
        </rtc:Configuration>
    </rtc:ConfigurationSet>
    <rtc:DataPorts xsi:type="rtcExt:dataport_ext" rtc:portType="DataInPort" rtc:name="JointVel" rtc:type="RTC::TimedDoubleSeq" rtcExt:position="LEFT">
        <rtcDoc:Doc rtcDoc:description="joint angular velocities [rad/s], from RMRC" rtcDoc:type="RTC::TimedDoubleSeq" rtcDoc:number="n (n = jointnum)" />
    </rtc:DataPorts>
    <rtc:DataPorts xsi:type="rtcExt:dataport_ext" rtc:portType="DataInPort" rtc:name="ThPos" rtc:type="RTC::TimedDoubleSeq" rtcExt:position="LEFT">
        <rtcDoc:Doc rtcDoc:description="joint angles J1..Jn [rad], then the gripper opening width [length_unit]" rtcDoc:type="RTC::TimedDoubleSeq" rtcDoc:number="n+1 (n = jointnum)" />
    </rtc:DataPorts>
    <rtc:DataPorts xsi:type="rtcExt:dataport_ext" rtc:portType="DataOutPort" rtc:name="Th" rtc:type="RTC::TimedDoubleSeq" rtcExt:position="RIGHT">
        <rtcDoc:Doc rtcDoc:description="the joint angles of the newest valid ThPos, with its timestamp (to RMRC)" rtcDoc:type="RTC::TimedDoubleSeq" rtcDoc:number="n (n = jointnum)" />
    </rtc:DataPorts>
    <rtc:DataPorts xsi:type="rtcExt:dataport_ext" rtc:portType="DataOutPort" rtc:name="JointGripVel" rtc:type="RTC::TimedDoubleSeq" rtcExt:position="RIGHT">
        <rtcDoc:Doc rtcDoc:description="the joint velocities of the newest valid JointVel, then the gripper open/close velocity [length_unit/s] (+ opens)" rtcDoc:type="RTC::TimedDoubleSeq" rtcDoc:number="n+1 (n = jointnum)" />
    </rtc:DataPorts>
    <rtc:DataPorts xsi:type="rtcExt:dataport_ext" rtc:portType="DataOutPort" rtc:name="GripperStatus" rtc:type="RTC::TimedDoubleSeq" rtcExt:position="RIGHT">
        <rtcDoc:Doc rtcDoc:description="mode, condition, width (-1 unknown), held width (0 none), reason" rtcDoc:type="RTC::TimedDoubleSeq" rtcDoc:number="5" />
    </rtc:DataPorts>
    <rtc:DataPorts xsi:type="rtcExt:dataport_ext" rtc:portType="DataOutPort" rtc:name="GripperState" rtc:type="RTC::GripperState" rtcExt:position="RIGHT">
        <rtcDoc:Doc rtcDoc:description="OpenRTM's RTC::GripperState, written with GripperStatus (offered when interfaces includes gripper)" rtcDoc:type="RTC::GripperState" rtcDoc:number="" />
    </rtc:DataPorts>
    <rtc:ServicePorts xsi:type="rtcExt:serviceport_ext" rtc:name="ComRHHandWrap" rtcExt:position="RIGHT">
        <rtc:ServiceInterface xsi:type="rtcExt:serviceinterface_ext" rtc:name="com_tool_ctrl" rtc:direction="Provided" rtc:instanceName="com_tool_ctrl" rtc:idlFile="idl/ComToolCtrl.idl" rtc:type="com_tool_ctrl" />
        <rtcDoc:Doc rtcDoc:description="provider com_tool_ctrl" />
    </rtc:ServicePorts>
    <rtc:ServicePorts xsi:type="rtcExt:serviceport_ext" rtc:name="Gripper" rtcExt:position="RIGHT">
        <rtc:ServiceInterface xsi:type="rtcExt:serviceinterface_ext" rtc:name="Gripper" rtc:direction="Provided" rtc:instanceName="Gripper" rtc:idlFile="idl/Gripper.idl" rtc:type="RTC::Gripper" />
        <rtcDoc:Doc rtcDoc:description="provider RTC::Gripper (offered when interfaces includes gripper)" />
    </rtc:ServicePorts>
    <rtc:ServicePorts xsi:type="rtcExt:serviceport_ext" rtc:name="ManipulatorCommonInterface_Middle" rtcExt:position="RIGHT">
        <rtc:ServiceInterface xsi:type="rtcExt:serviceinterface_ext" rtc:name="ManipulatorCommonInterface_Middle" rtc:direction="Provided" rtc:instanceName="ManipulatorCommonInterface_Middle" rtc:idlFile="idl/ManipulatorCommonInterface_Middle.idl" rtc:type="JARA_ARM::ManipulatorCommonInterface_Middle" />
        <rtc:ServiceInterface xsi:type="rtcExt:serviceinterface_ext" rtc:name="JARA_ARM_ManipulatorCommonInterface_Middle" rtc:direction="Provided" rtc:instanceName="JARA_ARM_ManipulatorCommonInterface_Middle" rtc:idlFile="idl/ManipulatorCommonInterface_Middle.idl" rtc:type="JARA_ARM::ManipulatorCommonInterface_Middle" />
        <rtcDoc:Doc rtcDoc:description="provider JARA_ARM::ManipulatorCommonInterface_Middle (offered when interfaces includes mci)" />
    </rtc:ServicePorts>
    <rtc:ServicePorts xsi:type="rtcExt:serviceport_ext" rtc:name="ManipulatorCommonInterface_Common" rtcExt:position="RIGHT">
        <rtc:ServiceInterface xsi:type="rtcExt:serviceinterface_ext" rtc:name="ManipulatorCommonInterface_Common" rtc:direction="Provided" rtc:instanceName="ManipulatorCommonInterface_Common" rtc:idlFile="idl/ManipulatorCommonInterface_Common.idl" rtc:type="JARA_ARM::ManipulatorCommonInterface_Common" />
        <rtc:ServiceInterface xsi:type="rtcExt:serviceinterface_ext" rtc:name="JARA_ARM_ManipulatorCommonInterface_Common" rtc:direction="Provided" rtc:instanceName="JARA_ARM_ManipulatorCommonInterface_Common" rtc:idlFile="idl/ManipulatorCommonInterface_Common.idl" rtc:type="JARA_ARM::ManipulatorCommonInterface_Common" />
        <rtcDoc:Doc rtcDoc:description="provider JARA_ARM::ManipulatorCommonInterface_Common (offered when interfaces includes mci)" />
    </rtc:ServicePorts>
    <rtc:Language xsi:type="rtcExt:language_ext" rtc:kind="Python" />
</rtc:RtcProfile>
